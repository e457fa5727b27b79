"""Names of a package imported on first use (PEP 562), so that importing the package stays cheap."""

import importlib


def lazy_names(package, public, modules=()):
    """The ``__getattr__`` and ``__dir__`` of a package whose public names are imported on first use.

    Parameters
    ----------
    package : dict
        The package's ``globals()``: a name, once imported, is kept there.
    public : dict of str -> str
        Public name -> dotted module that defines it.
    modules : sequence of str
        Public names that are modules themselves (imported whole).

    Returns
    -------
    __getattr__, __dir__ : callable
    """

    def __getattr__(name):
        module = public.get(name)
        if module is None:
            raise AttributeError(f"module {package['__name__']!r} has no attribute {name!r}")
        imported = importlib.import_module(module)
        value = imported if name in modules else getattr(imported, name)
        package[name] = value
        return value

    def __dir__():
        return sorted(set(package) | set(public))

    return __getattr__, __dir__
