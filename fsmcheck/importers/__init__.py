"""Other formats read as machines: KISS2."""
