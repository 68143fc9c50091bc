"""The interactive view in the browser (viser): a scene file's frames, its panel, its trajectory.
"""
