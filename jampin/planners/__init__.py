"""Adapters that let a sampling-based planner ask jampin whether a motion may jam.

:mod:`jampin.planners.ompl` holds an OMPL motion validator; it imports OMPL
(``pip install 'jampin[ompl]'``), so it is imported only when used: ``import jampin``
never loads OMPL.
"""
