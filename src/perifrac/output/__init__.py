"""Run outputs: summary.json, history.csv, VTK series, PNG plots."""
