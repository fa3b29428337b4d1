"""Scenario declarations, loading and validation; the image-formation presets."""
