# core library tests
