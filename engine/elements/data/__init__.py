"""The built-in sleeves and forms as JSON genotypes (a package so that setuptools ships them)."""
