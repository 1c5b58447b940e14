# filled in by the gpu tests
