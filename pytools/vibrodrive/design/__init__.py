"""Design studies beyond the paper (issue 10): phase maps, optimisation of V_s under
design constraints, energy per distance.  No matplotlib here (figures live in
`vibrodrive.design.figures`, imported only by the report entry point)."""
