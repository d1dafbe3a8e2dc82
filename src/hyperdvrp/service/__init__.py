"""The dispatch service: ``hyperdvrp serve`` runs a real day over HTTP, ``replay`` plays a benchmark against it.

* :mod:`.models` -- the JSON shapes (pydantic);
* :mod:`.storage` -- the durable tables (SQLite, in the results store's file);
* :mod:`.day` -- one day: a :class:`~hyperdvrp.simulation.DaySimulation` driven by posts and the clock;
* :mod:`.app` -- the FastAPI app (``create_app``);
* :mod:`.client` -- the replay client;
* :mod:`.night` -- the night job (``hyperdvrp train``).
"""
