"""The results store: its parquet tables and atomic writes, the rows a cell becomes, the background
writer, the reference annotations after a run, and meta.json."""
