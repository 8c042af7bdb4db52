"""The report of `bimnav experiment all`: its first table against the paper, assembled from the sections."""

from __future__ import annotations

from bimnav.experiments.report import headline


def test_the_report_opens_with_every_number_beside_the_paper_and_counts_the_disagreements():
    from bimnav.experiments.runner import agreement_table

    summaries = {"glass": {"headline": [headline("Fig. 10 ratio", "lower", "0.2 [0.1, 0.3]", "yes")]},
                 "study": {"headline": [headline("Table 3 time", "−47 s", "+80 s", "no: semantic slower"),
                                        headline("Table 3 area", "+80.79 m²", "+0.3 m²", "partly: not significant")]}}
    table = agreement_table(summaries)
    first = table.splitlines()[0]
    assert "2 of 3" in first and "Table 3 time" in first and "Table 3 area" in first and "Fig. 10" not in first
    assert "| figure | paper | bimnav (95 % interval, worst, N) | agrees? |" in table
    assert table.count("\n| ") == 4  # the header and the three rows
    assert agreement_table({}) == ""


def test_the_report_is_assembled_from_its_sections_with_the_table_first(tmp_path):
    from bimnav.experiments.report import write_section
    from bimnav.experiments.runner import assemble

    write_section(tmp_path / "glass", "glass", "## Glass\n\n![a plot](glass.png)", {
        "headline": [headline("Fig. 10 ratio", "lower", "0.33", "yes")]}, paper="Fig. 10.")
    write_section(tmp_path / "study", "study", "## Study", {
        "headline": [headline("Table 3 time", "−47 s", "+83 s", "no: semantic slower")]}, paper="Tables 2–3.")
    write_section(tmp_path / "hazard", "hazard", "## Hazard", {}, paper="Fig. 11.")
    summaries = assemble(tmp_path, {"glass": 1.0, "study": 2.0, "hazard": 3.0})
    text = (tmp_path / "README.md").read_text()
    table, glass, study = text.index("| figure |"), text.index("## Glass"), text.index("## Study")
    assert table < glass < study  # the table first, the sections in the runner's order
    assert "1 of 2 reproduced numbers do not agree" in text and "Not in this table" in text and "hazard" in text
    assert "![a plot](glass/glass.png)" in text  # a section's pictures found from the report's folder
    assert summaries["study"]["headline"][0]["agrees"].startswith("no")
