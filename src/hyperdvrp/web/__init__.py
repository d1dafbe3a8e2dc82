"""Pages that show a day in the browser.

:mod:`~hyperdvrp.web.export` writes one self-contained HTML file that replays a
finished run; :mod:`~hyperdvrp.web.live` mounts the live page on the dispatch
service.  Both draw with the same script (``static/day.js``) from the same
shape of data -- the service's ``/days/{id}/requests`` and ``/plan`` answers --
so a replayed day and a live one look and are tested alike.  Everything the
pages need is in ``static/``: they work offline.
"""
