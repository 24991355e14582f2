"""Bond families in CSR form and the partial-volume rule of paper Eq. (21)."""
