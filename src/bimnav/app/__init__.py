"""The edges of bimnav: command line, web GUI and API, reports and exports."""
