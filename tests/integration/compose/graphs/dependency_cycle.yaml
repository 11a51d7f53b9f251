name: dependency-cycle
components:
  a:
    executable: /bin/true
    depends_on: [b]
  b:
    executable: /bin/true
    depends_on: [a]
