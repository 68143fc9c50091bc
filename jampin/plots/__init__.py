"""Pictures (matplotlib, Agg backend, PNG files): plans over s, 3D scenes with their contacts.
"""
