"""Which of a script's or a page's many jobs to compose and validate.

Composing one configuration through Hydra costs a fraction of a second; a script's sweep of
opponents repeats the same configuration with another ``opponent.pr`` value each time, and
composing and validating it checks the same things for each value. :func:`covering` keeps
every distinct configuration apart from those values, and every value at least once."""

from __future__ import annotations

#: override keys whose values a script varies over one configuration: each a value the schema
#: checks on its own (a number, a name), whose composition and check no other key changes
VARYING = ("opponent.pr", "mlflow.experiment", "seeds", "seed_base")


def covering(jobs: list[list[str]], varying: tuple[str, ...] = VARYING) -> list[list[str]]:
    """The jobs (override lists, in order) that cover ``jobs``: the first job of each
    configuration (its overrides with the values of the ``varying`` keys left out), and every
    job with an override (``key=value``) that no job kept before it has. So every configuration
    and every value of every key is composed and validated at least once."""
    kept, shapes, words = [], set(), set()
    for job in jobs:
        if shape(job, varying) not in shapes or not set(job) <= words:
            kept.append(job)
            shapes.add(shape(job, varying))
            words.update(job)
    return kept


def shape(job: list[str], varying: tuple[str, ...] = VARYING) -> tuple[str, ...]:
    """A job's configuration apart from the values of the ``varying`` keys: its other overrides, sorted."""
    return tuple(sorted(w for w in job if w.partition("=")[0] not in varying))
