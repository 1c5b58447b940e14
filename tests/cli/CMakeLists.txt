# filled in by the cli tests
