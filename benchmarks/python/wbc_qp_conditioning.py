"""Why the WBC's single-stance QP refines: the conditioning of its condensed Hessian, measured.

Run (standalone; the ``runsim`` package with its ``_core`` extension must be importable)::

    python benchmarks/python/wbc_qp_conditioning.py [--seconds 3] [--push] [--every 4]

captures the WBC QPs of the MuJoCo closed loop exactly as ``bench_qp.py`` does
(``bench_qp.wbc_closed_loop``) and reports, for the single-stance and flight ticks:

* cond(H), the eigenvalues of H equal to ``WbcSettings.w_reg_force`` (to 1e-3 relative) and
  whether their eigenvectors are internal forces of the loaded foot (no torque component, zero
  sum of the corner forces), and the next eigenvalue;
* cond(H) after a Jacobi equilibration (D H D, D = diag(H)^-1/2), the best a fixed diagonal
  variable scaling (torques by their limits, forces by m g) can reach up to a factor ~n;
* verify()'s fast-path test of QpSolver (||H^-1|| * stationarity residual / max(1, ||x||inf)
  <= accuracy_tol), on the unrefined point of a cold solve (max_refinement_steps = 0), with
  three values of ||H^-1||: the comparison-matrix bound the solver uses when J0 = U^-1 is not
  formed, the exact ||H^-1||_2, and the exact ||Z (Z' H Z)^-1 Z'||_2 of the final working set
  (Z a basis of the null space of its active rows and bounds: the error of x lies in that
  subspace up to the active rows' residual);
* the share of warm solves of the sequence that refine, with the default settings.
"""

from __future__ import annotations

import argparse
import importlib.util
import sys
from pathlib import Path

import numpy as np

_BENCH = Path(__file__).resolve().parent / "bench_qp.py"
N_ACT = 12  # the model's actuated joints (WholeBodyController.n_act): the QP's first variables


def _bench_qp():
    spec = importlib.util.spec_from_file_location("bench_qp", _BENCH)
    bq = importlib.util.module_from_spec(spec)
    sys.modules["bench_qp"] = bq
    spec.loader.exec_module(bq)
    return bq


def comparison_bound(H: np.ndarray) -> float:
    """QpSolver::hinv_bound(): || M(U)^-1 M(U)^-T e ||inf >= ||H^-1||_2, H = U'U."""
    U = np.linalg.cholesky(H).T
    M = -np.abs(U)
    np.fill_diagonal(M, np.abs(np.diag(U)))
    return float(np.max(np.linalg.solve(M, np.linalg.solve(M.T, np.ones(len(H))))))


def analyse(seq: list, w_reg_force: float, n_act: int, accuracy_tol: float) -> dict[str, float]:
    core = importlib.import_module("runsim._core")
    cold = core.qp.QpSolver(64, 0, 64)
    cold.settings.max_refinement_steps = 0
    rows = []
    for p in seq:
        H, n = p.H, p.H.shape[0]
        args = (H, p.f, np.zeros((0, n)), np.zeros(0), p.A, p.l, p.u, p.lb, p.ub)
        w, V = np.linalg.eigh(H)
        at_reg = np.abs(w - w_reg_force) <= 1e-3 * w_reg_force
        vr = V[:, at_reg]
        internal = bool(at_reg.any()) and float(np.max(np.abs(vr[:n_act]))) < 1e-8 and float(
            np.max(np.abs(vr[n_act:].reshape(-1, 3, vr.shape[1]).sum(axis=0)))) < 1e-8
        nxt = float(w[~at_reg][0]) if (~at_reg).any() else float("nan")
        s = 1.0 / np.sqrt(np.diag(H))
        wj = np.linalg.eigvalsh(H * s[:, None] * s[None, :])
        cold.reset()
        cold.solve(*args)
        x = np.array(cold.x)
        r = cold.kkt.stationarity
        xs = max(1.0, float(np.max(np.abs(x))))
        act = [p.A[i] for i, z in enumerate(np.array(cold.z_in)) if z != 0.0]
        act += [np.eye(n)[j] for j, z in enumerate(np.array(cold.z_box)) if z != 0.0]
        if act:
            _, sv, vt = np.linalg.svd(np.array(act))
            Z = vt[int(np.sum(sv > 1e-12 * sv[0])):].T
        else:
            Z = np.eye(n)
        red = 1.0 / float(np.linalg.eigvalsh(Z.T @ H @ Z)[0]) if Z.shape[1] else 0.0
        rows.append((n, w[-1] / w[0], int(at_reg.sum()), internal, nxt, wj[-1] / wj[0], len(act),
                     comparison_bound(H) * r / xs, r / (w[0] * xs), red * r / xs,
                     np.linalg.cond(Z.T @ H @ Z) if Z.shape[1] else 1.0))
    o = np.array(rows, dtype=float)
    med = lambda k: float(np.median(o[:, k]))  # noqa: E731
    return {
        "ticks": len(rows), "n": med(0), "cond": med(1), "eig_at_w_reg_force": med(2),
        "internal_share": float(np.mean(o[:, 3])), "next_eig": med(4), "cond_jacobi": med(5),
        "active": med(6), "bound_cmp": med(7), "pass_cmp": float(np.mean(o[:, 7] <= accuracy_tol)),
        "bound_exact": med(8), "pass_exact": float(np.mean(o[:, 8] <= accuracy_tol)),
        "bound_reduced": med(9), "pass_reduced": float(np.mean(o[:, 9] <= accuracy_tol)),
        "cond_reduced": med(10),
    }


def warm_refining(seq: list) -> float:
    """Share of the solves of one persistent (warm) QpSolver over seq that refine."""
    core = importlib.import_module("runsim._core")
    warm = core.qp.QpSolver(64, 0, 64)
    refining = 0
    for p in seq:
        n = p.H.shape[0]
        warm.solve(p.H, p.f, np.zeros((0, n)), np.zeros(0), p.A, p.l, p.u, p.lb, p.ub)
        refining += warm.kkt.refinement_steps > 0
    return refining / len(seq)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=3.0, help="closed-loop run length")
    ap.add_argument("--push", action="store_true", help="the push run (mujoco_run_push.toml)")
    ap.add_argument("--per-phase", type=int, default=400, help="ticks captured per foot mode")
    ap.add_argument("--every", type=int, default=4, help="analyse every k-th tick (warm: all)")
    a = ap.parse_args(argv)
    bq = _bench_qp()
    core = importlib.import_module("runsim._core")
    ws = core.wbc.WbcSettings()
    tol = core.qp.QpSettings().accuracy_tol
    seqs = bq.wbc_closed_loop(a.seconds, a.push, a.per_phase)
    print(f"w_reg_force = {ws.w_reg_force:g}, w_reg_tau = {ws.w_reg_tau:g}, accuracy_tol = {tol:g}; "
          "medians over the ticks (pass: share of ticks whose fast-path test passes)\n")
    keys = ["ticks", "n", "cond", "eig_at_w_reg_force", "internal_share", "next_eig", "cond_jacobi",
            "active", "bound_cmp", "pass_cmp", "bound_exact", "pass_exact", "bound_reduced",
            "pass_reduced", "cond_reduced", "warm_refining"]
    print("| phase | " + " | ".join(keys) + " |")
    print("|---" * (len(keys) + 1) + "|")
    for ph in ("single stance", "flight"):
        seq = [p for run in seqs[ph] for p in run]
        if not seq:
            continue
        res = analyse(seq[:: max(1, a.every)], ws.w_reg_force, N_ACT, tol)
        res["warm_refining"] = warm_refining(seq)
        print(f"| {ph} | " + " | ".join(f"{res[k]:.3g}" for k in keys) + " |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
