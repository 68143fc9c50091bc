"""Contacts found on collision geometry (coal): contact pairs, features of touching polytopes,
the undeclared-pair clearance check and their numba kernels.
"""
