"""The one definition of an Aisle episode log: one MCAP file, written and read here.

Every message is JSON. Foxglove's topics carry Foxglove's well-known schema names with the
subset of Foxglove's JSON Schema that Aisle writes, so a log opens in Foxglove's 3D panel as
it is; Aisle's own topics (``aisle.*``) hold what analysis needs. The recorder registers
channels from :func:`runner.log.channels.topic_spec`, the reader checks against it, and the
runner builds every message with the builders instead of writing dicts.

- :mod:`~runner.log.topics`: topic names, per-robot topics, event and timing kinds, the
  schema version and the names of the metadata record and the scenario attachment;
- :mod:`~runner.log.schema_parts`, :mod:`~runner.log.foxglove`, :mod:`~runner.log.schemas`:
  the JSON Schema building blocks, Foxglove's well-known schemas and Aisle's own;
- :mod:`~runner.log.channels`: each topic's schema and encodings;
- :mod:`~runner.log.encoding`: a message's bytes;
- :mod:`~runner.log.values`, :mod:`~runner.log.messages`, :mod:`~runner.log.scene`: the
  message builders, the world drawn as a 3-D scene among them;
- :mod:`~runner.log.metadata`: the run's metadata record;
- :mod:`~runner.log.recorder`, :mod:`~runner.log.reader`: writing and reading the file;
- :mod:`~runner.log.errors`: what goes wrong with a log file.

The package imports nothing from the rest of :mod:`runner`, so analysis reads logs without
the simulation.
"""
