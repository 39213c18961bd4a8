"""Pendant's launcher: the stack description (launch/stack.yaml), the supervisor, timed scenarios,
bus providers, the configuration overlay, the analysis and pendantctl (launch/README.md)."""
