"""Other formats read as machines: KISS2 and Graphviz DOT."""
