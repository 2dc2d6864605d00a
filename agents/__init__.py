"""agents: learners on sparse features (true online TD(lambda)), GVFs and a Horde.

- :class:`TrueOnlineTD`, :class:`SharedTraceTD`: true online TD(lambda), O(active) per step.
"""

from agents.td import SharedTraceTD, TrueOnlineTD

__all__ = [
    # learners
    "SharedTraceTD",
    "TrueOnlineTD",
]
