"""Evolution jobs: admission (is a spec runnable, and how big), the jobs table, the
supervisor thread of the server, and the worker process that runs one job.
"""
