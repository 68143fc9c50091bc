"""The decision of Theorem 1: certificates, Motzkin alternatives, the margin LP, presolve and exact
arithmetic. Imports only the package's base modules and :mod:`jampin.solvers`.
"""
