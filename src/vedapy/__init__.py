"""vedapy: Virtual Environment for Dynamic AFM."""
__version__ = "0.1.0"
