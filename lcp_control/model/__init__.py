"""The electrically driven arm: its rigid-body model (Pinocchio, from URDF), motors, drives,
the electric plant, disturbances and plant variations. Imports :mod:`lcp_control.core` only."""
