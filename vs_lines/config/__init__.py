"""Scenario declarations, loading and validation."""
