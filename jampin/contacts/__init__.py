"""Contacts and their kinematics: contact kinds (points, faces), patches, the contact layout,
contact frames and relative-velocity Jacobians. Imports only the base modules and :mod:`jampin.decision`.
"""
