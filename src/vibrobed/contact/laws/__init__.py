"""The contact laws, one module each; the module's name is the law's (see :mod:`vibrobed.contact.law`).

Nothing is imported here: :mod:`vibrobed.contact.registry` lists these modules from the
folder and imports one when it is asked for.
"""
