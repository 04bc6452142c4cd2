"""
Build-time symbolic work: the derivation and the code generators (``make generate``).

The only package that imports sympy. It writes the generated modules
(``model/_generated.py``, ``model/_generated_batched.py``,
``simulation/_generated.py``) once; the runtime imports those and never this package.
"""
