"""Mutants that survive because they cannot change any result, each with the argument.

Keys are planted mutant ids (mutation/planted.py) or mutmut mutant names; a survivor
without an entry here is reported as a gap in the tests.  NOT_EQUIVALENT says, for gaps
left open, what the mutant changes and why no test pins it (yet)."""

EQUIVALENT: dict[str, str] = {
    "C03-no-v-reset-restart":
        "practically: the branch needs a forward slide whose velocity reaches -v_eps (the indicator "
        "v + v_eps) while F >= F+ again, but there a = (F - F+)/(M + m) >= 0, so v is not falling: only a "
        "grazing coincidence reaches it (likewise backward), and an input step would have to land in the "
        "v_eps/|a| (about 1e-10 s) the velocity spends in (-v_eps, 0); what the reset then removes is at "
        "most v_eps = 1e-10 of velocity, below every tolerance (no point found where it shows)",
    "C15-reset-switches":
        "model_initialize runs only from fmi2/fmi3 ExitInitializationMode, reachable only from "
        "Instantiate/Reset, whose reset_instance zeroes the whole core; set_core refuses a state taken "
        "after initialization while the instance is before it, and before initialization nothing counts "
        "switches: the counters are already 0",
    "C16-reset-friction-work":
        "as C15: W_friction_done is zeroed by reset_instance's memset of the core before every "
        "initialisation, and no booking happens before it",
    "C23-illinois-plain-falsi":
        "in results: the root stays bracketed and b approaches it from the crossed side; when a stagnates "
        "the interval b - a no longer shrinks below tol, so the loop runs its ROOT_MAX_ITER = 200 "
        "iterations, over which plain regula falsi's linear convergence (on a quarter step, where the "
        "indicator is nearly linear) brings b to the root to rounding: the same event time, more "
        "indicator evaluations (a cost a benchmark sees, not a test)",
    # ── mutmut, vibrodrive.rules ──
    **{f"vibrodrive.rules.x_correlation__mutmut_{n}":
       "the dtype given to np.asarray only matters for inputs that are not numbers already (strings); "
       "for the float, int and bool arrays every caller passes, a - a.mean() is the same float array"
       for n in (3, 5, 7, 9)},
    "vibrodrive.rules.x_correlation__mutmut_19":
        "den <= 1e-300 only for a constant signal (den = 0, and then a @ b = 0 too): 0/0 gives NaN as "
        "the guarded branch does (with a RuntimeWarning); signals of amplitude 1e-150 do not occur",
    "vibrodrive.rules.x_correlation__mutmut_22":
        "> or >= differ only at den == 1e-300 exactly, which no sampled signal of this model reaches",
    "vibrodrive.rules.x_phases_opposite__mutmut_8":
        "< or <= differ only where |cos((phi10 - phi30)/2)| equals 0.5 to the last bit; the rule labels "
        "measured or swept phases, none of which lands there (phases_equal has the same boundary)",
    # ── mutmut, vibrodrive.theory.averaging ──
    "vibrodrive.theory.averaging.x__G__mutmut_28":
        "np.stack(..., axis=+1) instead of axis=-1: _core returns arrays of shape (M,) for the (M, 3) rows X "
        "(_G is only called with 2-D X), so the stacked result is 2-D and axes 1 and -1 are the same axis",
    **{f"vibrodrive.theory.averaging.x__finish__mutmut_{n}":
       "the AveragingResult is built with valid=None/True instead of False, but res.valid is assigned "
       "bool(conditions_21 and not diverged) before _finish returns and nothing reads it in between"
       for n in (4, 12)},
    "vibrodrive.theory.averaging.x__newton__mutmut_1":
        "_newton's default cm=True is never used: its only callers (solve, solve_line) always pass cm, "
        "and averaging_batch has its own loop (_newton_rows)",
    **{f"vibrodrive.theory.averaging.x__newton__mutmut_{n}":
       "the stall counter np.zeros(M) as float instead of int: it only counts up by booleans (0/1) to at "
       "most 40 and is compared with 3, exact in float"
       for n in (33, 35)},
    **{f"vibrodrive.theory.averaging.x_eta_from_averaging__mutmut_{n}":
       "np.asarray(t) without dtype=float: t is a time (numbers); for ints or floats Omega * t + phi is the "
       "same float array (Omega is a float), so y1, y20 and eta are identical"
       for n in (18, 20)},
    **{f"vibrodrive.theory.averaging.x_jacobian__mutmut_{n}":
       "np.array([a, theta, V]) without dtype=float: for real numbers x is a float array, or an int one "
       "when all three are ints, and x + d, x - d (d float) and abs(x[j]) are then the same floats"
       for n in (5, 7)},
    **{f"vibrodrive.theory.averaging.x_solve_line__mutmut_{n}":
       "np.asarray(...) without dtype=float on numeric arguments: every value is converted again by "
       "_as_params (float(eps), ..., tuple(float(x) for x in phi)), so the parameter sets are identical"
       for n in (6, 8, 14, 16)},
    "vibrodrive.theory.averaging.x_solve_line__mutmut_17":
        "phi[:, 1] instead of phi[:, 0] in np.broadcast_arrays: that fifth array only sets the number of "
        "points (its broadcast value `_` is discarded), and every column of phi has the same shape",
    "vibrodrive.theory.averaging.x__newton__mutmut_2":
        "practically: a 41st pass of the loop runs only if some row is still active after 40, i.e. it has not "
        "converged (|G| > 1e-12) although at least 38 of its 40 steps cut |G| by 30 % or more (3 lesser ones "
        "stop it): a linear rate held over 38 steps, which Newton's quadratic convergence at a regular root "
        "excludes and the clipped steps far from one (where |G| is flat in a and V) cannot make. Measured "
        "(2026-12-15): at most 19 passes over 120 000 random starts (log a in [-24, 6], any theta, |V| <= 9) "
        "on 40 random parameter sets and at most 18 for solve (both models) on 400 and solve_line on 40",
    "vibrodrive.theory.averaging.x__newton__mutmut_40":
        "practically: nrm >= tol instead of nrm > tol keeps a row active only if its residual norm is "
        "exactly 1e-12 to the bit; it then tries one more damped step, kept only if it lowers the norm",
    "vibrodrive.theory.averaging.x__unique__mutmut_6":
        "practically: the dedup key of solve_line's roots uses exp(theta) for a: copies of one root with theta "
        "2 pi apart are kept as two rows, which only lets the continuation run its remaining sweeps from the "
        "same roots (nothing new converges) and _finish removes the copies (theta mod 2 pi); two distinct roots "
        "would merge only if they shared theta and V to 1e-7",
    **{f"vibrodrive.theory.averaging.x__unique__mutmut_{n}":
       "practically: the dedup key of solve_line's roots takes cos V or sin V for one of cos theta, sin theta: "
       "copies of one root (theta mod 2 pi) still share the key; two distinct roots of a point would merge "
       "only if they shared a, V and the other of cos/sin theta to 1e-7"
       for n in (8, 10)},
    "vibrodrive.theory.averaging.x__unique__mutmut_12":
        "practically: the dedup grid 1/(1e7 + 1) instead of 1e-7 only moves which copies of a root, closer "
        "than 1e-7, fall on either side of a rounding boundary; copies left over only let the continuation "
        "run its remaining sweeps from the same roots and _finish removes them (1e-6)",

    # ── mutmut, vibrodrive.analysis.stickslip ──
    **{f"vibrodrive.analysis.stickslip.x__cols__mutmut_{n}":
       "a column read without dtype float/int (to_numpy() / astype(None)): for the numeric columns of a frame "
       "as simulate returns it (or read back from CSV) the values are the same numbers, and every use - "
       "comparisons with 0/1/-1, the set {-1, 0, 1} - {ma, mb}, LETTER.get (hash(1.0) == hash(1)), "
       "differences, np.interp, np.rint - gives the same results for int and float"
       for n in (2, 6, 8, 10, 12)},
    **{f"vibrodrive.analysis.stickslip.x_eta_correlation__mutmut_{n}":
       "the eta column read without dtype=float: rules.correlation converts both signals with "
       "np.asarray(x, float) itself"
       for n in (5, 8)},
    "vibrodrive.analysis.stickslip.x_switching_pattern__mutmut_9":
        "module x read without dtype=float: it is only compared (x[j + 1] > x[j]), the same for int and float",
    "vibrodrive.analysis.stickslip.x_switching_pattern__mutmut_54":
        "_segment_modes gets None for t: it never reads t (only mode, time_stuck, switches and x)",
    "vibrodrive.analysis.stickslip.x_switching_pattern__mutmut_72":
        "len(seq) > 2 instead of > 1 before dropping a last mode equal to the first: a mode is appended only "
        "when it differs from the one before, so a two-entry seq never ends with its first mode",
    "vibrodrive.analysis.stickslip.x_stick_intervals__mutmut_69":
        "ds >= 0 instead of ds > 0 for a stick episode inside one interval: with ds = 0 the appended "
        "(mid, mid) has zero length and the final `if b > a` drops it",
    "vibrodrive.analysis.stickslip.x__segment_modes__mutmut_39":
        "the marker of an unresolvable interval 100 instead of 99: neither is a mode, both print as '?' "
        "(LETTER.get(m, '?')) and differ from every real mode in the merge test",

    # ── mutmut, vibrodrive.fmu.simulation ──
    "vibrodrive.fmu.simulation.x__window_result__mutmut_1":
        "_window_result's default unit=2.0 is never used: its two callers (steady_state, "
        "steady_state_model_exchange) always pass the unit",
    **{f"vibrodrive.fmu.simulation.x__window_result__mutmut_{n}":
       "the samples converted without dtype=float: they are the float arrays FMUDriver.get returns or lists "
       "of np.interp floats, and for integer samples every later expression (X / unit, differences over "
       "t1 - t0, np.rint) gives the same values"
       for n in (6, 8)},
    "vibrodrive.fmu.simulation.x__window_result__mutmut_54":
        "the switch counts kept as floats (astype(None)): they are whole numbers after np.rint and are "
        "turned into ints where they leave (int(sw.sum()), int(x) per module)",

    "vibrodrive.theory.averaging.x__finish__mutmut_36":
        "max(axis=+1) instead of axis=-1 over fbar's (n, 3) residuals: the same axis of a 2-D array",
    "vibrodrive.theory.averaging.x__finish__mutmut_70":
        "(dtheta - pi) % 2 pi instead of (dtheta + pi) % 2 pi: the two differ by 2 pi before the modulo, "
        "so the wrapped angle difference is the same",
    "vibrodrive.theory.averaging.x__finish__mutmut_94":
        "the solution loop filters on theta <= 100 (always true, theta is reduced mod 2 pi) instead of "
        "a <= 100: when some a > 100 the result is diverged and its solutions are cleared, otherwise every "
        "a is <= 100 and both filters keep all",
    "vibrodrive.theory.averaging.x__finish__mutmut_117":
        "the rho function averaging_batch passes is ignored and each solution's rho_i recomputed by "
        "velocity_coefficients: solve_points' rho_i are those of velocity_coefficients bit for bit (its "
        "contract, tested in test_averaging_points and test_mutation_kills), so only the time differs",
    "vibrodrive.theory.averaging.x__finish__mutmut_97":
        "the eigenvalues function averaging_batch passes is ignored and each Jacobian recomputed: "
        "solve_points' eigenvalues are those of jacobian bit for bit (its contract, tested in "
        "test_averaging_points and test_mutation_kills), so only the time differs",
    **{f"vibrodrive.theory.averaging.x__newton__mutmut_{n}":
       "practically: the pseudo-inverse fallback runs only when np.linalg.solve finds a stacked J + 1e-13 I "
       "exactly singular (a zero pivot), which needs an exact cancellation in a finite-difference Jacobian; "
       "no probe or test point reaches it"
       for n in (107, 108, 109, 110)},
    **{f"vibrodrive.theory.averaging.{name}":
       "practically: a comparison made inclusive (or exclusive) at a tolerance edge - it differs only for a "
       "value exactly on the edge to the bit (a residual norm of exactly 1e-9 or 1e-7, an amplitude of "
       "exactly 100, V exactly equal to rho_i, a difference of exactly 1e-6)"
       for name in ("x__finish__mutmut_17", "x__finish__mutmut_38", "x__finish__mutmut_57", "x__finish__mutmut_65",
                    "x__finish__mutmut_75", "x__finish__mutmut_81", "x__finish__mutmut_92", "x__finish__mutmut_95",
                    "x__finish__mutmut_145", "x__newton__mutmut_45", "x__newton__mutmut_178",
                    "x__newton__mutmut_183", "x_solve_line__mutmut_32", "x_solve_line__mutmut_58")},
    **{f"vibrodrive.theory.averaging.{name}":
       "practically: _finish's duplicate test loosened or tightened where copies of one root agree to "
       "~1e-9 (they converged to |G| < 1e-9) and distinct roots differ by far more than 1e-6: it changes "
       "the result only for two distinct roots of one point agreeing in a, theta or V to the loosened bound"
       for name in ("x__finish__mutmut_53", "x__finish__mutmut_59", "x__finish__mutmut_61",
                    "x__finish__mutmut_66", "x__finish__mutmut_76")},

    **{f"vibrodrive.theory.averaging.x_solve_line__mutmut_{n}":
       "practically: the continuation's `changed` is always true, so solve_line runs all its sweeps even "
       "when one changes nothing: those re-solve from the same converged roots, their copies are merged by "
       "_unique (1e-7) behind the rows already there and by _finish (1e-6), which keeps the first copy; "
       "after the full search, `continuation()` then runs again whenever that search ran (not only when "
       "it found a root), which re-solves from the same roots likewise"
       for n in (52, 64)},
    "vibrodrive.theory.averaging.x_solve_line__mutmut_90":
        "`return` for `break` in continuation(): the loop is the nested function's last statement, so "
        "leaving the loop and returning from the function are the same",

    "vibrodrive.theory.averaging.x_solve__mutmut_8":
        "the early return at divergence taken only for an infinite |y10|max: for a finite |y10|max > 100 "
        "the roots are searched, but _finish then flags the result diverged (|y10|max > A_DIVERGE), clears "
        "the solutions and writes the same message, which depends only on the parameters and validity",
    "vibrodrive.theory.averaging.x_solve__mutmut_27":
        "the diverged early return passes a (1, 3) zero row with an empty residual vector: numpy's boolean "
        "index with the empty mask selects no row, so _finish sees no candidate as with zeros((0, 3))",
    "vibrodrive.theory.averaging.x_solve__mutmut_28":
        "the diverged early return passes zeros((0, 4)) instead of zeros((0, 3)): no row either way",
    "vibrodrive.theory.averaging.x__newton__mutmut_46":
        "practically: the run-off guard |log a| < 26 instead of < 25 keeps iterating rows with a between "
        "e^-26 and e^-25 (or e^25 and e^26) a little longer; no root of interest lies there (a > 100 is "
        "divergence) and every probe gives identical results",
    **{f"vibrodrive.theory.averaging.{name}":
       "practically: a comparison made inclusive (or exclusive) at a tolerance edge - it differs only for a "
       "value exactly on the edge to the bit (|y10|max exactly 100, V exactly -rho_i, the largest real part "
       "of the eigenvalues exactly -1e-7 max(1, |ev|))"
       for name in ("x_solve__mutmut_15", "x__finish__mutmut_150", "x__finish__mutmut_156")},
    **{f"vibrodrive.theory.averaging.x__finish__mutmut_{n}":
       "practically: the stability margin -1e-7 max(1, |ev|) scaled differently (-1e-7 / max(1, |ev|), "
       "-1e-7 max(2, |ev|)): a solution's verdict changes only if its largest real part lies between the two "
       "margins, within 2e-7 of zero - a centre up to the Jacobian's differencing error, reported not stable "
       "either way"
       for n in (157, 164)},
    "vibrodrive.analysis.stickslip.x_switching_pattern__mutmut_11":
        "without an x column the direction of a slide from rest and back is read from t / 0 instead of t * 0: "
        "for the times of a frame (>= 0: runs start from rest at 0 and never go back) t / 0 is nan at 0 and "
        "inf after, so x[j + 1] > x[j] is false as for the flat t * 0 and the slide is reported backward "
        "alike (numpy warns about the division)",

    # ── mutmut, vibrodrive.parameters ──
    "vibrodrive.parameters.xǁDimensionlessǁ__post_init____mutmut_21":
        "`if paper or True`: paper (the module's _PAPER) is None only while PAPER itself is built, from a "
        "Dimensional with every field given, so no field is None then and the condition is not evaluated; "
        "afterwards paper is always set",

    "vibrodrive.theory.averaging.x__core__mutmut_1":
        "_core's default cm=True is never used: its callers (fbar, _G, averaging_batch) always pass cm",
    **{f"vibrodrive.theory.averaging.x_averages__mutmut_{n}":
       "V, theta, k converted without dtype=float: for real numbers (ints included) every expression they "
       "enter (-V / rho, cos/sin theta, (1 + k) / pi) is the same float"
       for n in (29, 31)},
    **{f"vibrodrive.theory.averaging.x_fbar__mutmut_{n}":
       "a, theta or V converted without dtype=float: for real numbers (ints included) _core's expressions "
       "and afth / a give the same floats"
       for n in (24, 26, 28, 30, 32, 34)},

    **{f"vibrodrive.theory.averaging.x_velocity_coefficients__mutmut_{n}":
       "`- 0 * c1` instead of `+ 0 * c1` (the term only broadcasts module 2's coefficient to c1's shape): "
       "x - 0 * c1 equals x + 0 * c1 for every finite x and c1 (at most the sign of a zero result differs, "
       "and -0.0 == 0.0 in every use: hypot, products, comparisons)"
       for n in (59, 91)},

    **{f"vibrodrive.theory.averaging.x_solve__mutmut_{n}":
       "extra_starts converted without dtype=float: for numbers (ints included) np.log of the a column and "
       "the stacking with the float start grid give the same float rows"
       for n in (48, 50)},
    "vibrodrive.theory.averaging.x_solve__mutmut_52":
        "reshape(-2, 3) instead of reshape(-1, 3): numpy (2.4 here) takes any negative size as the one "
        "unknown dimension, so the shape is the same",

}


NOT_EQUIVALENT: dict[str, str] = {
    # empty since 2026-12-15: every mutant mutmut did not kill is argued equivalent above
    # (the reasons once given here went with the tests that killed those mutants)
}
