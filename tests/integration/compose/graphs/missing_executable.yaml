name: missing-executable
components:
  pong:
    executable: /bin/true
  ping:
    executable: lola_no_such_program
    depends_on: [pong]
