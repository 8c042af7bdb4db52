"""Reproductions of the paper's experiments: each writes a Markdown section, figures and summary.json."""
