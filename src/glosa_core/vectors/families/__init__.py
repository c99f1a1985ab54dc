"""One module per vector family (area): its output fields and the cases, row by row.

Each family module defines ``FIELDS`` (the output fields of its file) and ``build``, which
adds its cases to a :class:`~glosa_core.vectors.families._common.Builder`;
:func:`glosa_core.vectors.generate.build_vector_files` assembles the files.
"""
