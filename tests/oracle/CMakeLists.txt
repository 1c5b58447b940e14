# filled in by the oracle tests
