"""Planted mutants: plausible bugs, each one (file, exact original snippet, replacement).

Each is applied to a temporary copy of the project (never to the work tree); the
snippet must occur exactly once in its file, otherwise the campaign stops with a
message naming the mutant, so that a rewrite of the sources shows up as a mutant
to retarget rather than as a silently skipped one.

`tests` is the test subset run against the mutant (pytest node ids or files,
-k expressions allowed as a separate "-k EXPR" entry); C mutants rebuild the FMU.
"""
from __future__ import annotations

from dataclasses import dataclass, field

MODEL, SOLVER = "fmu_build/src/model.c", "fmu_build/src/solver.c"
RULES, RK4 = "pytools/vibrodrive/rules.py", "pytools/vibrodrive/paper/fang_xu_2012/rk4.py"

# tests a C mutant is run against, cheapest and most discriminating first
C_TESTS = ["tests/test_independent_references.py", "tests/test_negative_cases.py", "tests/test_interface.py",
           "tests/test_fmu.py", "tests/test_analysis.py", "tests/test_driver.py", "tests/test_fmu_state.py",
           "tests/test_chattering_guard.py",
           "-k", "not rk4 and not cli and not rebuilt and not chain_length"]


@dataclass(frozen=True)
class Mutant:
    id: str
    file: str
    original: str
    replacement: str
    what: str
    tests: list = field(default_factory=lambda: list(C_TESTS))
    source: str = "own"          # "issue 12" for the bugs of the table

    @property
    def is_c(self) -> bool:
        return self.file.endswith((".c", ".h"))


MUTANTS = [
    # ── the table (these survived the suite before issue 12) ──
    Mutant("C01-rate-neighbour", MODEL,
           "if (i > 0) dF -= p->c * (dy[IX(i)] - dy[IX(i - 1)]);",
           "if (i + 1 < N_MODULES) dF -= p->c * (dy[IX(i + 1)] - dy[IX(i)]);",
           "stuck indicator's rate: the left spring's term uses the right neighbour", source="issue 12"),
    Mutant("C02-no-extremum-search", SOLVER,
           "} else if ((z0[j] > 0 && dza[j] < 0 && dz[j] > 0) || (z0[j] < 0 && dza[j] > 0 && dz[j] < 0)) {",
           "} else if (0) {",
           "find_event skips the search for an indicator's extremum inside a step", source="issue 12"),
    Mutant("C03-no-v-reset-restart", MODEL,
           "/* still driven the same way but past rest: restart the slide at rest */\n"
           "                y[IV(i)] = 0.0;",
           "/* mutant: the slide restarts with the overshoot velocity */",
           "no v reset when a module restarts its slide from rest", source="issue 12"),
    Mutant("C04-hmax-half-period", SOLVER, "return TWO_PI / w / 8.0;", "return TWO_PI / w / 2.0;",
           "h_max = T/2 instead of T/8", source="issue 12"),
    Mutant("P05-converge-atol-100x", RULES,
           "CONVERGE_RTOL, CONVERGE_ATOL = 1e-3, 1e-5", "CONVERGE_RTOL, CONVERGE_ATOL = 1e-3, 1e-3",
           "steady_state's convergence atol 100x looser", source="issue 12",
           tests=["tests/test_negative_cases.py", "tests/test_rules.py"]),
    Mutant("P06-rk4-stiffness", RK4, "        K[i, i + 1] = K[i + 1, i] = 1.0\n    return K",
           "        K[i, i + 1] = K[i + 1, i] = 1.0\n    K[n // 2, n // 2] += 1.0  # mutant: middle -2 -> -1\n    return K",
           "one stiffness entry of the paper's RK4 changed", source="issue 12",
           tests=["tests/test_independent_references.py", "-k", "rk4"]),
    Mutant("C07-backward-friction-F-plus", MODEL,
           "case MODE_BACKWARD: return -model_F_minus(&model->p);",
           "case MODE_BACKWARD: return -model_F_plus(&model->p);",
           "backward sliding uses F+ (the issue: passed the bookkept energy balance)", source="issue 12"),
    Mutant("C08-dense-output-term", SOLVER, "s->rc[3][i] = dy - h * k7[i] - bspl;", "s->rc[3][i] = dy - h * k7[i];",
           "one term of the dense output dropped (the issue: caught by one test only)", source="issue 12"),
    # ── sign bugs ──
    Mutant("C09-sign-left-spring", MODEL, "if (i > 0) f -= p->c * (y[IX(i)] - y[IX(i - 1)]);",
           "if (i > 0) f += p->c * (y[IX(i)] - y[IX(i - 1)]);", "left spring pushes the wrong way"),
    Mutant("C10-sign-backward-indicator", MODEL, "z[2 * i + 1] = F[i] + Fm;", "z[2 * i + 1] = F[i] - Fm;",
           "stuck module leaves backward at F = +F- instead of -F-"),
    Mutant("C11-sign-rate-drive", MODEL, "double dF = drive_rate * d.co[i];", "double dF = -drive_rate * d.co[i];",
           "rate of the drive force with the wrong sign (extremum search misled)"),
    Mutant("C12-sign-cos-phase", MODEL, "d->co[i] = ca * model->cos_phase[i] - sa * model->sin_phase[i];",
           "d->co[i] = ca * model->cos_phase[i] + sa * model->sin_phase[i];",
           "cos(omega tau + phase) with the wrong sign of the sin product (drive power, xi_dot)"),
    # ── neighbour bugs ──
    Mutant("C13-neighbour-eta", MODEL, "if (i + 1 < N_MODULES) out->eta[i] = y[IX(i + 1)] - y[IX(i)];",
           "if (i + 1 < N_MODULES) out->eta[i] = y[IX(i + 1)] - y[IX(0)];",
           "eta[2] measured from module 1 instead of module 2"),
    Mutant("C14-neighbour-rate-self", MODEL, "if (i + 1 < N_MODULES) dF += p->c * (dy[IX(i + 1)] - dy[IX(i)]);",
           "if (i + 1 < N_MODULES) dF += p->c * (dy[IX(i + 1)] - dy[IX(i + 1)]);",
           "stuck indicator's rate ignores the right spring"),
    # ── reset bugs ──
    Mutant("C15-reset-switches", MODEL, "model->switches[i] = 0;\n", "\n",
           "switch counters not reset when the instance is re-initialised"),
    Mutant("C16-reset-friction-work", MODEL, "model->W_friction_done[i] = 0.0;\n", "\n",
           "booked friction work not reset on re-initialisation"),
    Mutant("C17-reset-events-at-instant", SOLVER, "s->events_at_instant = 1;", "s->events_at_instant++;",
           "the per-instant event counter never resets: a long run reports chattering"),
    Mutant("C18-reset-stuck-since", MODEL, "if (mode == MODE_STUCK) model->stuck_since[i] = t;",
           "if (mode == MODE_STUCK) model->stuck_since[i] = model->t_base;",
           "stick start booked at the step's base instead of the event time"),
    # ── tolerance bugs ──
    Mutant("C19-tol-atol-1000x", SOLVER, "atol = model->p.tolerance;", "atol = 1e3 * model->p.tolerance;",
           "step error control's atol 1000x looser than the tolerance parameter"),
    Mutant("C20-tol-root-1e-6", SOLVER, "1e-15 * s->h_dense) / s->h_dense;", "1e-6 * s->h_dense) / s->h_dense;",
           "event located to 1e-6 of a step instead of 1e-15"),
    Mutant("C21-tol-v-eps-10000x", MODEL, "z[2 * i] = y[IV(i)] + p->v_eps;", "z[2 * i] = y[IV(i)] + 1e4 * p->v_eps;",
           "forward slide ends at v = -1e-6 instead of -v_eps"),
    Mutant("C22-tol-rest-threshold", MODEL, "if (F <= -model_F_minus(p)) return MODE_BACKWARD;",
           "if (F <= -model_F_plus(p)) return MODE_BACKWARD;",
           "rest rule: backward threshold F+ instead of F-"),
    Mutant("C25-reset-keeps-parameters", "fmu_build/src/fmi2.c",
           "memset(&inst->core, 0, sizeof inst->core);\n    model_default_parameters(&inst->core.model.p);",
           "memset(&inst->core, 0, sizeof inst->core);",
           "fmi2Reset leaves the parameters zeroed instead of restoring their defaults"),
    Mutant("C26-reset-solver-kept", "fmu_build/src/solver.c", "memset(s, 0, sizeof *s);\n", "\n",
           "solver state (step size, counters, dense output) not cleared when a run starts"),
    Mutant("P27-no-early-window", RULES,
           "converged = converged and abs((Xe1 - Xe0) / (e1 - e0) - V) <= rtol * abs(V) + atol",
           "pass  # mutant: the early window is ignored",
           "settling's stricter rule dropped: only the two halves of the window must agree",
           tests=["tests/test_rules.py", "tests/test_negative_cases.py"]),
    # ── root finding and booking ──
    Mutant("C23-illinois-plain-falsi", SOLVER, "if (side == -1) fa *= 0.5;", "if (side == -1) fa *= 1.0;",
           "root finder: plain regula falsi on one side (slower convergence, same root)"),
    Mutant("C24-time-stuck-base", MODEL, "model->time_stuck_done[i] += t - model->stuck_since[i];",
           "model->time_stuck_done[i] += model->t_base - model->stuck_since[i];",
           "stuck time booked up to the step's base instead of the event time"),
]
