"""Datasets, sweeps and reports; :func:`load_sample` reads one sample folder."""

from sweeps.load import Sample, SampleError, load_sample

__all__ = ["Sample", "SampleError", "load_sample"]
