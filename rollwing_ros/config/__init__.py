"""Rig configurations (YAML files beside this module) and how the project reads its YAML."""
