"""Plans parametrized by one number s: plan points, sweeps, verdict boundaries, uncertain friction,
the plain-text report, recipes for workers and the executors that run chunks of work.
"""
