"""Input/output: atomic result files, run metadata, rendering."""
