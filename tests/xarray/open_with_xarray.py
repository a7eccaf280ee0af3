"""Opens each group of a simulation result with xarray's h5netcdf engine, as
a user would, and checks the dimensions, their coordinates and the data
against h5py.

    python3 open_with_xarray.py <hash>.h5

Prints one line per group; exits 1 on the first mismatch, 3 when xarray,
h5netcdf or h5py is missing (the caller decides whether that is a skip)."""
import sys

try:
    import h5py
    import numpy as np
    import xarray as xr
    import h5netcdf  # noqa: F401  (the engine)
except ImportError as e:
    print(f"missing module: {e}")
    sys.exit(3)


def fail(msg):
    print("FAIL", msg)
    sys.exit(1)


path = sys.argv[1]
h = h5py.File(path, "r")
nz, ns = int(h.attrs["nz"]), int(h.attrs["ns"])
want_dims = {
    "fields": {"time": len(h["fields/time"]), "z": nz, "s": ns},
    "series": {"time": len(h["series/time"])},
    "lines": {"time": len(h["series/time"]), "z": nz, "s": ns},
    "modes": {"time": len(h["series/time"]), "m": len(h["modes/m"]), "n": len(h["modes/n"])},
}
for group, dims in want_dims.items():
    try:
        ds = xr.open_dataset(path, engine="h5netcdf", group=group)
    except Exception as e:  # the failure this test exists for
        fail(f"/{group}: xarray cannot open it: {type(e).__name__}: {e}")
    if dict(ds.sizes) != dims:
        fail(f"/{group}: dimensions {dict(ds.sizes)}, expected {dims}")
    for d in dims:
        if d not in ds.coords:
            fail(f"/{group}: dimension {d} has no coordinate")
        c = ds.coords[d]
        if not np.array_equal(c.values, h[f"{group}/{d}"][:]):
            fail(f"/{group}: coordinate {d} differs from h5py")
        if not c.attrs.get("units") or not c.attrs.get("long_name"):
            fail(f"/{group}: coordinate {d} has no units/long_name")
    if not ds.data_vars:
        fail(f"/{group}: no data variables")
    for name, v in ds.data_vars.items():
        raw = h[f"{group}/{name}"]
        if v.shape != raw.shape or not np.array_equal(v.values, raw[:]):
            fail(f"/{group}/{name}: differs from h5py")
        if any(d.startswith("phony_dim") for d in v.dims):
            fail(f"/{group}/{name}: unlabelled dimension in {v.dims}")
        if not v.attrs.get("units"):
            fail(f"/{group}/{name}: no units")
    print(f"/{group}: {len(ds.data_vars)} variables over {dict(ds.sizes)}")
    ds.close()
# The lines along z are on z, those along s on s.
lines = xr.open_dataset(path, engine="h5netcdf", group="lines")
if lines["w_savg"].dims != ("time", "z") or lines["w_z0"].dims != ("time", "s"):
    fail(f"/lines: dims {lines['w_savg'].dims}, {lines['w_z0'].dims}")
w = xr.open_dataset(path, engine="h5netcdf", group="fields")["w"]
if w.dims != ("time", "z", "s"):
    fail(f"/fields/w dims {w.dims}")
print("OK")
