"""Reads a run's XDMF sidecars with VTK's own vtkXdmfReader (what ParaView
uses) and compares every frame and field with the HDF5 file read by h5py.

    python3 check_with_vtk.py <hash>.xmf <hash>.h5 [<hash>.view.xmf]

Prints one line per check; exits 1 on the first mismatch, 3 when vtk or
h5py is missing (the caller decides whether that is a skip)."""
import sys

try:
    import h5py
    import numpy as np
    import vtk
    from vtk.util.numpy_support import vtk_to_numpy
except ImportError as e:
    print(f"missing module: {e}")
    sys.exit(3)


def reader(path):
    r = vtk.vtkXdmfReader()
    r.SetFileName(path)
    r.UpdateInformation()
    steps = r.GetOutputInformation(0).Get(vtk.vtkStreamingDemandDrivenPipeline.TIME_STEPS())
    return r, list(steps or [])


def frame(r, t):
    r.UpdateTimeStep(t)
    return r.GetOutputDataObject(0)


def fail(msg):
    print("FAIL", msg)
    sys.exit(1)


xmf, h5path = sys.argv[1], sys.argv[2]
h = h5py.File(h5path, "r")
# Format 5 keeps the frames' times in /fields; formats 1-4 at the root.
times = h["fields/time"][:] if "fields/time" in h else h["time"][:]
r, steps = reader(xmf)
if not np.array_equal(np.array(steps), times):
    fail(f"time steps {steps[:3]}… against {times[:3]}…")
nz, ns = h["fields/w"].shape[1:]
for k, t in enumerate(times):
    out = frame(r, t)
    if out.GetNumberOfPoints() != nz * ns:
        fail(f"frame {k}: {out.GetNumberOfPoints()} points, expected {nz * ns}")
    for name in ["u", "v", "w", "q1", "q2"]:
        got = vtk_to_numpy(out.GetPointData().GetArray(name))
        want = h[f"fields/{name}"][k].ravel()
        if got.shape != want.shape or not np.array_equal(got.view(np.uint64), want.view(np.uint64)):
            fail(f"frame {k} {name}: differs from /fields/{name} (shape {got.shape})")
print(f"fields: {len(times)} frames x 5 fields bit-exact")

if len(sys.argv) > 3:
    v, steps = reader(sys.argv[3])
    R = float(h.attrs["model_R"])
    lz = float(h.attrs["lz"])
    dz, ds = lz / nz, 2 * np.pi * R / ns
    zz, jj = np.meshgrid(np.arange(nz), np.arange(ns + 1), indexing="ij")
    jw = jj % ns
    for k, t in enumerate(times):
        out = frame(v, t)
        pts = vtk_to_numpy(out.GetPoints().GetData()).reshape(nz, ns + 1, 3)
        f = {n: h[f"fields/{n}"][k] for n in ["u", "v", "w", "q1", "q2"]}
        theta0 = jj * ds / R
        ref = np.stack([R * np.cos(theta0), R * np.sin(theta0), zz * dz], axis=-1)
        if not np.allclose(pts, ref, rtol=0, atol=1e-4 * R):
            fail(f"view frame {k}: points off the undeformed cylinder by {np.abs(pts - ref).max()}")
        theta = (jj * ds + f["v"][zz, jw]) / R
        rad = R - f["w"][zz, jw]
        want = np.stack([rad * np.cos(theta), rad * np.sin(theta), zz * dz + f["u"][zz, jw]], axis=-1)
        disp = vtk_to_numpy(out.GetPointData().GetArray("displacement")).reshape(nz, ns + 1, 3)
        # Warp By Vector at scale 1: the deformed shell.
        if not np.allclose(ref + disp, want, rtol=0, atol=1e-4 * R):
            fail(f"view frame {k}: points + displacement off the deformed shell by {np.abs(ref + disp - want).max()}")
        w = vtk_to_numpy(out.GetPointData().GetArray("w")).reshape(nz, ns + 1)
        if not np.array_equal(w, f["w"][zz, jw].astype(np.float32)):
            fail(f"view frame {k}: w differs")
        d = vtk_to_numpy(out.GetPointData().GetArray("director")).reshape(nz, ns + 1, 3)
        # Tangent to the cylinder, along the director angle from the axis.
        psi = 0.5 * np.arctan2(f["q2"], f["q1"])[zz, jw]
        order = np.sqrt(2) * np.hypot(f["q1"], f["q2"])[zz, jw]
        if not np.allclose(d[..., 2], order * np.cos(psi), atol=1e-5):
            fail(f"view frame {k}: director's axial part differs")
        radial = d[..., 0] * np.cos(theta) + d[..., 1] * np.sin(theta)
        if not np.allclose(radial, 0, atol=1e-5):
            fail(f"view frame {k}: director leaves the surface by {np.abs(radial).max()}")
        around = -d[..., 0] * np.sin(theta) + d[..., 1] * np.cos(theta)
        if not np.allclose(around, order * np.sin(psi), atol=1e-5):
            fail(f"view frame {k}: director's circumferential part differs")
        p = vtk_to_numpy(out.GetPointData().GetArray("psi_deg")).reshape(nz, ns + 1)
        # The same angle modulo 180°, within a half-turn of the frame's mean.
        turns = (p - np.degrees(psi)) / 180.0
        if not np.allclose(turns, np.round(turns), atol=1e-5):
            fail(f"view frame {k}: psi_deg is not psi modulo 180")
        centre = np.degrees(0.5 * np.arctan2(f["q2"].sum(), f["q1"].sum()))
        if not (np.all(p > centre - 90 - 1e-3) and np.all(p <= centre + 90 + 1e-3)):
            fail(f"view frame {k}: psi_deg leaves the half-turn about {centre}")
    print(f"view: {len(times)} frames, the deformed shell and the director match h5py")
print("OK")
