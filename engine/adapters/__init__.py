"""The one boundary between the schemas and the engine.

:mod:`.from_schemas` turns validated documents (``schemas``) into the engine's own
values; nothing else in the engine's drawing, curve and element code reads a schema
model. (The other direction, an engine value as a document, is the engine's own
JSON — ``form_to_dict``, ``line_to_dict`` — validated by the caller that stores it.)
"""
