"""Coaching: what an averaged group tells about the athlete, in a coach's words.

``feedback`` scores and ranks every repetition against the group's template and finds the
moments it departs most (with ``anatomy``: the body behind a skeleton's joints, ``departures``:
how far and which way a joint departs, ``moments``: picking and saying them); ``progress``
follows one athlete's techniques across sessions. Qt-free, over ``core`` and the body roles of
``recognition``.
"""
