"""External timing anchors for `cargo xtask bench`: one fd2-euler step
(docs/model.md §3, the arithmetic of crates/model/src/rhs.rs written with
whole-array numpy/JAX operations and periodic `roll`s) at 614², in f64 and
f32, numpy and (when installed) JAX on the CPU. Prints one line per
(library, precision): `anchor <library> <precision> <ms per step>`.

Not a solver: only its time is used. Its five rates are checked against a
point-by-point transcription of the equations at two points of a grid with
dz ≠ ds (`check`), so the timed code computes the equations, not something
cheaper.
"""

import sys
import time

import numpy as np


def coefficients(xp, dtype):
    # docs/model.md §4 defaults with the Fig. 2a-like point of the bench.
    E, h, nu, R, eta, gamma, Gamma, A, L = 1.0, 1.0, 0.3, 100.0, 1.0, 1.0, 1.0, 1.0, 0.5
    zeta, lam = -0.04, 0.01
    c = dict(
        c=E * h / (1 - nu * nu), g=E * h / (1 + nu), nu=nu, d=E * h**3 / (12 * (1 - nu * nu)),
        zh=zeta * h, lh=lam * h, ir=1 / R, p=0.0, ie=1 / eta, ig=1 / gamma, G=Gamma, A=A, L=L,
    )
    return {k: dtype(v) for k, v in c.items()}


def make_rhs(xp, dtype, dz, ds):
    k = coefficients(xp, dtype)
    i2dz, i2ds, idz2, ids2 = (dtype(v) for v in (0.5 / dz, 0.5 / ds, 1 / dz**2, 1 / ds**2))
    half, two, one = dtype(0.5), dtype(2.0), dtype(1.0)

    def Dz(f):
        return (xp.roll(f, -1, 0) - xp.roll(f, 1, 0)) * i2dz

    def Ds(f):
        return (xp.roll(f, -1, 1) - xp.roll(f, 1, 1)) * i2ds

    def lap(f):
        return (xp.roll(f, -1, 0) + xp.roll(f, 1, 0) - two * f) * idz2 + (
            xp.roll(f, -1, 1) + xp.roll(f, 1, 1) - two * f
        ) * ids2

    def rhs(u, v, w, q1, q2):
        wz, ws = Dz(w), Ds(w)
        ezz = Dz(u) + half * wz * wz
        ess = Ds(v) - w * k["ir"] + half * ws * ws
        ezs = half * (Ds(u) + Dz(v)) + half * wz * ws
        nzz = k["c"] * (ezz + k["nu"] * ess) - k["zh"] * q1
        nss = k["c"] * (ess + k["nu"] * ezz) + k["zh"] * q1
        nzs = k["g"] * ezs - k["zh"] * q2
        fz, fs = nzz * wz + nzs * ws, nzs * wz + nss * ws
        ru = (Dz(nzz) + Ds(nzs)) * k["ie"]
        rv = (Dz(nzs) + Ds(nss)) * k["ie"]
        rw = (-k["d"] * lap(lap(w)) + Dz(fz) + Ds(fs) + nss * k["ir"] + k["p"]) * k["ig"]
        bulk = k["A"] * (one - two * (q1 * q1 + q2 * q2))
        r1 = k["G"] * (bulk * q1 + k["L"] * lap(q1) - k["lh"] * half * (ezz - ess))
        r2 = k["G"] * (bulk * q2 + k["L"] * lap(q2) - k["lh"] * ezs)
        return ru, rv, rw, r1, r2

    return rhs


def state(n, dtype):
    rng = np.random.default_rng(1)
    q0 = 1 / np.sqrt(2)
    fields = [np.zeros((n, n)), np.zeros((n, n)), 1e-3 * (rng.random((n, n)) - 0.5),
              np.full((n, n), 0.0), np.full((n, n), q0)]
    return [f.astype(dtype) for f in fields]


def check():
    """The vectorised rates against all five computed point by point from
    the neighbours (an independent transcription of docs/model.md §3), at
    two points, on a grid with dz ≠ ds; and the f32 step stays f32."""
    n, dz, ds = 16, 1.3, 0.7
    rhs = make_rhs(np, np.float64, dz, ds)
    rng = np.random.default_rng(3)
    f = [0.1 * rng.random((n, n)) for _ in range(5)]
    got = rhs(*f)
    u, v, w, q1, q2 = f
    k = coefficients(np, np.float64)

    def at(a, i, j):
        return a[i % n, j % n]

    def dz_(a, i, j):
        return (at(a, i + 1, j) - at(a, i - 1, j)) / (2 * dz)

    def ds_(a, i, j):
        return (at(a, i, j + 1) - at(a, i, j - 1)) / (2 * ds)

    def lap_(a, i, j):
        return (at(a, i + 1, j) + at(a, i - 1, j) - 2 * at(a, i, j)) / dz**2 + (
            at(a, i, j + 1) + at(a, i, j - 1) - 2 * at(a, i, j)
        ) / ds**2

    def strain(i, j):
        wz, ws = dz_(w, i, j), ds_(w, i, j)
        ezz = dz_(u, i, j) + wz * wz / 2
        ess = ds_(v, i, j) - at(w, i, j) * k["ir"] + ws * ws / 2
        ezs = (ds_(u, i, j) + dz_(v, i, j)) / 2 + wz * ws / 2
        return ezz, ess, ezs, wz, ws

    def stress(i, j):
        ezz, ess, ezs, wz, ws = strain(i, j)
        nzz = k["c"] * (ezz + k["nu"] * ess) - k["zh"] * at(q1, i, j)
        nss = k["c"] * (ess + k["nu"] * ezz) + k["zh"] * at(q1, i, j)
        nzs = k["g"] * ezs - k["zh"] * at(q2, i, j)
        return nzz, nss, nzs, nzz * wz + nzs * ws, nzs * wz + nss * ws

    def field(idx):
        class F:
            def __getitem__(self, ij):
                return stress(*ij)[idx]
        return F()

    def d_of(idx, axis, i, j):
        s_ = field(idx)
        if axis == 0:
            return (s_[i + 1, j] - s_[i - 1, j]) / (2 * dz)
        return (s_[i, j + 1] - s_[i, j - 1]) / (2 * ds)

    def lapw(i, j):
        return lap_(w, i, j)

    for i, j in ((5, 7), (0, n - 1)):
        ru = (d_of(0, 0, i, j) + d_of(2, 1, i, j)) * k["ie"]
        rv = (d_of(2, 0, i, j) + d_of(1, 1, i, j)) * k["ie"]
        bil = (lapw(i + 1, j) + lapw(i - 1, j) - 2 * lapw(i, j)) / dz**2 + (
            lapw(i, j + 1) + lapw(i, j - 1) - 2 * lapw(i, j)
        ) / ds**2
        rw = (-k["d"] * bil + d_of(3, 0, i, j) + d_of(4, 1, i, j) + stress(i, j)[1] * k["ir"] + k["p"]) * k["ig"]
        ezz, ess, ezs, _, _ = strain(i, j)
        a, b = at(q1, i, j), at(q2, i, j)
        bulk = k["A"] * (1 - 2 * (a * a + b * b))
        r1 = k["G"] * (bulk * a + k["L"] * lap_(q1, i, j) - k["lh"] * (ezz - ess) / 2)
        r2 = k["G"] * (bulk * b + k["L"] * lap_(q2, i, j) - k["lh"] * ezs)
        for name, want, have in zip(("u", "v", "w", "q1", "q2"), (ru, rv, rw, r1, r2), got):
            assert abs(want - have[i, j]) <= 1e-12 * max(1.0, abs(want)), (name, i, j, want, have[i, j])
    narrow = make_rhs(np, np.float32, dz, ds)(*[a.astype(np.float32) for a in f])
    assert all(r.dtype == np.float32 for r in narrow), [r.dtype for r in narrow]


def time_numpy(n, dtype, steps):
    rhs = make_rhs(np, dtype, 1.0, 1.0)
    f = state(n, dtype)
    dt = dtype(0.05)
    best = float("inf")
    for _ in range(3):
        t0 = time.perf_counter()
        for _ in range(steps):
            r = rhs(*f)
            f = [a + dt * b for a, b in zip(f, r)]
        best = min(best, (time.perf_counter() - t0) / steps)
    return best


def time_jax(n, dtype, steps):
    import jax
    import jax.numpy as jnp

    jax.config.update("jax_enable_x64", True)
    rhs = make_rhs(jnp, dtype, 1.0, 1.0)
    dt = dtype(0.05)

    @jax.jit
    def step(f):
        r = rhs(*f)
        return [a + dt * b for a, b in zip(f, r)]

    f = [jnp.asarray(a) for a in state(n, dtype)]
    f = step(f)
    jax.block_until_ready(f)
    best = float("inf")
    for _ in range(3):
        t0 = time.perf_counter()
        for _ in range(steps):
            f = step(f)
        jax.block_until_ready(f)
        best = min(best, (time.perf_counter() - t0) / steps)
    return best


def main():
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 614
    steps = int(sys.argv[2]) if len(sys.argv) > 2 else 20
    check()
    for name, dtype in (("f64", np.float64), ("f32", np.float32)):
        print(f"anchor numpy {name} {1e3 * time_numpy(n, dtype, steps):.3f}", flush=True)
    try:
        import jax  # noqa: F401
    except ImportError:
        print("anchor jax unavailable", flush=True)
        return
    for name, dtype in (("f64", np.float64), ("f32", np.float32)):
        print(f"anchor jax {name} {1e3 * time_jax(n, dtype, steps):.3f}", flush=True)


if __name__ == "__main__":
    main()
