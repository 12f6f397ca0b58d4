"""soccer-farm's configuration, installed as the package ``orchestration.conf`` (pyproject.toml
maps this folder there): the YAML files of Hydra's config groups (docs/reading.md).

A package so that the files ship with an install as package data; code finds them with
``importlib.resources.files("orchestration.conf")`` (``orchestration.config.CONF_DIR``) and
Hydra with ``pkg://orchestration.conf`` (:mod:`orchestration.app`).
"""
