"""Descriptions as plain values: the arm (URDF/MJCF, chain, flange), the part as 3D lines, the scene's
and imaging presets, the shipped files."""
