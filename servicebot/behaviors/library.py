"""Imports every module that defines behaviours, so that the registry knows them all."""
from servicebot.behaviors import basic  # noqa: F401
from servicebot.behaviors import hri  # noqa: F401
from servicebot.behaviors import perception  # noqa: F401
from servicebot.behaviors import manipulation  # noqa: F401
from servicebot.behaviors import navigation  # noqa: F401
