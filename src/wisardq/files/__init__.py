"""The file system beneath every command: what wisardq may write, replace and remove (issue 23).

- :mod:`~wisardq.files.removal`: removal by directory descriptor, never through a symbolic link;
- :mod:`~wisardq.files.manifest`: the record of what wisardq wrote into a folder, which alone may be
  replaced or removed;
- :mod:`~wisardq.files.target_lock`: one writer per output folder or file;
- :mod:`~wisardq.files.disk`: a full disk (or a read-only one) is a clear error with its own exit code.
"""
