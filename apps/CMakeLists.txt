# command-line tool
