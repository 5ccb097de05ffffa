"""The laws and the multi-rate loop: admittance, action force, force levels, filters, safety, robot interface,
the scalar loop (one trial, any plant), the lock-step engine (many simulated trials at once), recorder, vocabulary.

May import statecharts and plant (its protocol; the lock-step engine its trays), and nothing else of runtime:
everything above builds on it.
"""
