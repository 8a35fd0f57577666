"""Input and output: trajectory writers, counterexample files."""
