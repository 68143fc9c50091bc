"""Robots and scene models: URDF loading and checks, example-robot-data, primitive workpieces and
the bundled URDFs. Imports the layers below (contacts, decision, solvers) only.
"""
