"""NumPy models of tanspace: formula (9) and the TBN baseline, in float64 and
bit-exact fixed point, with the spec they all derive from. No simulator import."""
