"""The ``jampin`` command: one module per command, its output, exit codes and Ctrl-C handling.
The only layer that imports the bundled scenes (:mod:`jampin.scenes`).
"""
