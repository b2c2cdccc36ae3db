"""Builders that turn a mechanism at a configuration into ``(J_C, J_T, active)``.

Each builder lives in its own module (``grasp``, ``stewart``, ``planar``, ...);
import from the module.
"""
