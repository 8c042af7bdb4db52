"""The command line, a test module per command (a package: its names repeat those of the modules tested
elsewhere, e.g. test_simulate)."""
