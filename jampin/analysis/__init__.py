"""The analysis of one configuration or a stack of them: conditions 1–3, statics, the jamming
matrix, E_J, first-order stability, results and batches; the numpy pipeline and its compiled twin.
"""
