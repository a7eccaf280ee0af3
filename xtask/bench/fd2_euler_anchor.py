"""External timing anchors for `cargo xtask bench`: one fd2-euler step
(docs/model.md §3, the arithmetic of crates/model/src/rhs.rs written with
whole-array numpy/JAX operations and periodic `roll`s) at 614², in f64 and
f32, numpy and (when installed) JAX on the CPU. Prints one line per
(library, precision): `anchor <library> <precision> <ms per step>`.

Not a solver: only its time is used. Its rates are checked once against a
plain loop over one interior point (`check`), so the timed code computes
the equations, not something cheaper.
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
    """The vectorised rates against one point computed by hand, in f64."""
    n = 16
    rhs = make_rhs(np, np.float64, 1.0, 1.0)
    rng = np.random.default_rng(3)
    f = [0.1 * rng.random((n, n)) for _ in range(5)]
    got = rhs(*f)
    u, v, w, q1, q2 = f
    k = coefficients(np, np.float64)

    def at(a, i, j):
        return a[i % n, j % n]

    def stress(i, j):
        wz = (at(w, i + 1, j) - at(w, i - 1, j)) / 2
        ws = (at(w, i, j + 1) - at(w, i, j - 1)) / 2
        ezz = (at(u, i + 1, j) - at(u, i - 1, j)) / 2 + wz * wz / 2
        ess = (at(v, i, j + 1) - at(v, i, j - 1)) / 2 - at(w, i, j) * k["ir"] + ws * ws / 2
        ezs = ((at(u, i, j + 1) - at(u, i, j - 1)) / 2 + (at(v, i + 1, j) - at(v, i - 1, j)) / 2) / 2 + wz * ws / 2
        nzz = k["c"] * (ezz + k["nu"] * ess) - k["zh"] * at(q1, i, j)
        nss = k["c"] * (ess + k["nu"] * ezz) + k["zh"] * at(q1, i, j)
        nzs = k["g"] * ezs - k["zh"] * at(q2, i, j)
        return nzz, nss, nzs

    i, j = 5, 7
    nzz = lambda a, b: stress(a, b)[0]
    nzs = lambda a, b: stress(a, b)[2]
    ru = ((nzz(i + 1, j) - nzz(i - 1, j)) / 2 + (nzs(i, j + 1) - nzs(i, j - 1)) / 2) * k["ie"]
    assert abs(ru - got[0][i, j]) < 1e-12 * max(1.0, abs(ru)), (ru, got[0][i, j])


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
