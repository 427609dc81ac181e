"""Terrain records: registering, uploading and preparing terrains, and showing them (docs/design.md §2)."""
