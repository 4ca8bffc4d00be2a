"""Mutants that survive because they cannot change any result, each with the argument.

Keys are planted mutant ids (mutation/planted.py) or mutmut mutant names; a survivor
without an entry here is reported as a gap in the tests."""

EQUIVALENT: dict[str, str] = {
    "C03-no-v-reset-restart":
        "practically: a slide ends at v = -v_eps (the indicator is v + v_eps), and restarts in the same "
        "direction only if F crossed the threshold in the v_eps/|a| before; the reset then removes at most "
        "v_eps = 1e-10 of velocity, below every tolerance (no point found where it shows)",
    "C15-reset-switches":
        "model_initialize only ever runs on a zeroed model: fmi2Instantiate and fmi2Reset memset it "
        "(fmi2.c reset_instance), so the counters are already 0",
    "C16-reset-friction-work":
        "as C15: W_friction_done is zeroed by reset_instance's memset before every initialisation",
    "C23-illinois-plain-falsi":
        "the root stays bracketed and is approached from the crossed side; with the Illinois halving "
        "kept on the other side only the number of iterations changes, and the located time is the "
        "same to the root tolerance (1e-15 of a step)",
}
