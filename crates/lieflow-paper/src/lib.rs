//! Yun and Yamamoto (1992), reproduced from first principles with lieflow: every claim, the computed figures, the verdicts and the errata.
