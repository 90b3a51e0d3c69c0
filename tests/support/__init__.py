"""Helpers and fixtures the tests share: builders of stores, configs, plugins and terrains."""
