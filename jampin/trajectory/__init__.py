"""Trajectories in, verdict intervals out: :func:`jampin.check_trajectory`, its paths, chunks and report.
"""
