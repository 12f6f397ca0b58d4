"""soccer-farm's configuration: the YAML files of Hydra's config groups (docs/reading.md).

A package so that the files ship with an install as package data; code finds them with
``importlib.resources.files("conf")`` (``soccer.config.CONF_DIR``) and Hydra with
``pkg://conf`` (:mod:`orchestration.app`).
"""
