# Repeated start-stop: three short full-speed extensions, then three shorter retractions
# (retraction is faster), an operator inching the boom; it stays off its end stops.
name: start_stop
duration_s: 14.0  # s
command:
  - {t: 0.0, u: 0.0}
  - {t: 1.0, u: 1.0}
  - {t: 1.5, u: 0.0}
  - {t: 2.5, u: 1.0}
  - {t: 3.0, u: 0.0}
  - {t: 4.0, u: 1.0}
  - {t: 4.5, u: 0.0}
  - {t: 6.5, u: -1.0}
  - {t: 6.85, u: 0.0}
  - {t: 8.5, u: -1.0}
  - {t: 8.85, u: 0.0}
  - {t: 10.5, u: -1.0}
  - {t: 10.85, u: 0.0}
