"""Lark grammar files of ldlf, shipped as package data (read with importlib.resources)."""
