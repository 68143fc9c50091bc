"""Advice on a plan: which joints to make compliant (role search), holding efforts, and the
per-contact diagnosis of a ``possible`` verdict.
"""
