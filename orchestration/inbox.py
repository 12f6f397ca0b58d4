"""The sweep's event inbox: a Ray actor on the driver's node (:mod:`orchestration.farm`).

A module of its own with no imports, so that the actor's process (a Ray worker of its own)
imports only this file and not the trial's stack (numba, the simulator, the learners)."""


class Inbox:
    """Tasks ``put`` events without waiting for an answer; the driver takes all of them with
    one ``drain`` call per poll."""

    def __init__(self):
        self.events: list = []

    def put(self, event) -> None:
        self.events.append(event)

    def drain(self) -> list:
        out, self.events = self.events, []
        return out
