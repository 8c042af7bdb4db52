"""What bimnav writes for other tools and people: Nav2 maps and masks, the semantic map and route graph,
previews, BCF files and their snapshots, the survey and inspection reports, route text."""
