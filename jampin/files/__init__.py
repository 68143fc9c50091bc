"""Files: scene files (TOML) and their expressions, trajectory files (CSV, NPZ), the sweep's CSV
table and the whole-or-nothing writing of every output file.
"""
