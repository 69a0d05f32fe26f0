"""Where the time of one GP fit goes: cProfile and the primitives' timings.

cProfile of one Laplace-logit and one EP-probit fit on the first hold-out split's 418 training
rows of bench_gp.py's Figure A table, with the time of the primitives grouped (Cholesky, potri,
triangular solves, kernel, likelihood), and a micro-timing of each primitive at n = 418, with
1 BLAS thread and with the library's default threads.

    .venv/bin/python benchmarks/bench_gp_profile.py
"""

from __future__ import annotations

import cProfile
import io
import os
import pstats
import time

import numpy as np
from scipy.linalg import solve_triangular
from threadpoolctl import threadpool_limits

from grasplab.evaluate import stratified_splits
from grasplab.learn import gp_inference as gi
from grasplab.learn.gp import GPClassifier
from grasplab.learn.preprocess import ZScore

from _timing import load
from bench_gp import grasp_table


def _primitive_timings(U, K, sw, reps=20):
    """Seconds per call of each primitive at this n (1 BLAS thread is set by the caller), as the
    optimiser calls them: into a reusable workspace."""
    n = K.shape[0]
    ws = gi.Workspace(n)
    L = gi._factor(sw, K, ws.L)
    v = np.random.default_rng(0).standard_normal(n)
    M = np.outer(v, v) - np.eye(n)
    cases = {
        "_factor (B = I + sw K sw, potrf in place)": lambda: gi._factor(sw, K, ws.L),
        "_b_inverse (potri + symmetrise)": lambda: gi._b_inverse(L, ws),
        "_b_inverse_diag (trtri + column norms)": lambda: gi._b_inverse_diag(L, ws),
        "_solve_b (two trsv)": lambda: gi._solve_b(L, v),
        "solve_triangular(L, n x n)": lambda: solve_triangular(L, sw[:, None] * K, lower=True, check_finite=False),
        "K @ vector": lambda: K @ v,
        "K @ (n x n) (gemm)": lambda: K @ M,
        "se_kernel (into a buffer)": lambda: gi.se_kernel(U, U, 1.0, out=ws.T),
        "kernel_traces": lambda: gi.kernel_traces(M, K, U),
        "kernel_traces_outer": lambda: gi.kernel_traces_outer(v, K, U),
        "kernel_matvecs": lambda: gi.kernel_matvecs(K, U, v),
    }
    out = {}
    for name, fn in cases.items():
        fn()
        t0 = time.perf_counter()
        for _ in range(reps):
            fn()
        out[name] = (time.perf_counter() - t0) / reps
    return out


# cProfile sees LAPACK/BLAS calls (f2py objects) inside the gp_inference helpers that make
# them, and ``@`` inside the function that uses it; group the helpers by what they do.
GROUPS = {
    "Cholesky (_factor: B and potrf)": ("_factor",),
    "inverse (_b_inverse potri, _b_inverse_diag trtri, _z_matrix)": ("_b_inverse", "_z_matrix"),
    "triangular solves (_solve_b, solve_triangular)": ("_solve_b", "solve_triangular"),
    "kernel (se_kernel, kernel_traces, kernel_matvecs)": ("se_kernel", "kernel_traces", "kernel_matvecs"),
    "likelihood (log_lik, ep_moments)": ("log_lik", "ep_moments", "_log_sigmoid", "_inv_mills", "log_ndtr", "logaddexp"),
}


def _profile_fit(model, X, y) -> dict:
    prof = cProfile.Profile()
    with threadpool_limits(1):
        t0 = time.perf_counter()
        prof.enable()
        model.fit(X, y)
        prof.disable()
        wall = time.perf_counter() - t0
    stats = pstats.Stats(prof)
    rows = []
    for (file, line, func), (cc, nc, tt, ct, _) in stats.stats.items():
        rows.append({"func": f"{os.path.basename(file)}:{line}({func})", "ncalls": nc, "tottime": tt, "cumtime": ct})
    total_tt = sum(r["tottime"] for r in rows)
    grouped = {}
    for gname, keys in GROUPS.items():
        sel = [r for r in rows if any(k in r["func"] for k in keys)]
        # tottime of the wrappers themselves plus the numpy/scipy helpers they call (cumtime of
        # the outermost wrapper would double count nested ones, e.g. cholesky -> _cholesky).
        grouped[gname] = sum(r["tottime"] for r in sel)
    grouped["everything else (Newton/EP loop bodies incl. their @ matmuls, validation, L-BFGS-B)"] = total_tt - sum(
        grouped.values()
    )
    s = io.StringIO()
    pstats.Stats(prof, stream=s).sort_stats("tottime").print_stats(18)
    return {"wall_s": wall, "n_evaluations": int(model._n_evaluations), "profiled_total_s": total_tt,
            "groups_tottime_s": grouped, "top_tottime": s.getvalue(),
            "calls": {r["func"]: r["ncalls"] for r in sorted(rows, key=lambda r: -r["tottime"])[:40]}}


def profile() -> dict:
    X, y, _ = grasp_table()
    tr, _ = stratified_splits(y, 1, 0.2, 0)[0]
    Z = ZScore().fit(X[tr]).transform(X[tr])
    yt = y[tr]
    print(f"Profile: one fit at n={Z.shape[0]}, 1 BLAS thread, {load()}", flush=True)
    out = {}
    for label, model in (("laplace-logit", GPClassifier(inference="laplace", likelihood="logit")),
                         ("ep-probit", GPClassifier())):
        res = _profile_fit(model, Z, yt)
        with threadpool_limits(1):
            t0 = time.perf_counter()
            model.fit(Z, yt)
            res["wall_unprofiled_s"] = time.perf_counter() - t0
        res["iterations_final_posterior"] = int(model.posterior_.iterations)
        out[label] = res
        print(f"\n== {label}: {res['wall_unprofiled_s']:.3f} s unprofiled ({res['wall_s']:.3f} s under cProfile),"
              f" {res['n_evaluations']} evaluations")
        for g, v in res["groups_tottime_s"].items():
            print(f"   {v:7.3f} s  {100 * v / res['profiled_total_s']:5.1f} %  {g}")
        print(res["top_tottime"])
    fitted = GPClassifier(inference="laplace", likelihood="logit").fit(Z, yt)
    U = gi.scaled_inputs(Z, fitted.length_scale_)
    K = gi.se_kernel(U, U, fitted.signal_std_**2)
    with threadpool_limits(1):
        prim1 = _primitive_timings(U, K, fitted.posterior_.sqrt_w)
    with threadpool_limits(None):
        prim_default = _primitive_timings(U, K, fitted.posterior_.sqrt_w, reps=5)
    out["primitives_1thread_s"] = prim1
    out["primitives_default_threads_s"] = prim_default
    print(f"Primitive timings at n={Z.shape[0]} (ms per call; 1 BLAS thread | default threads):")
    for k in prim1:
        print(f"   {1e3 * prim1[k]:8.3f} | {1e3 * prim_default[k]:8.3f}  {k}")
    return out


if __name__ == "__main__":
    profile()
