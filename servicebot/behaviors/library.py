"""Imports every module that defines behaviours, so that the registry knows them all."""
from servicebot.behaviors import basic  # noqa: F401
