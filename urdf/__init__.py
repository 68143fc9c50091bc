"""URDF files bundled with jampin (installed as the package data ``jampin.urdf``)."""
