#!/bin/sh
# man.sh BIN - the vcoil(1) man page on stdout, generated from `BIN --help` and each
# command's --help (so the page says what the program says).
BIN=${1:?usage: man.sh BIN}
# roff-safe text: backslashes doubled, a leading . or ' protected
esc() { sed -e 's/\\/\\\\/g' -e "s/^\\([.']\\)/\\\\\\&\\1/"; }
echo ".TH VCOIL 1 \"\" \"vcoil\" \"User Commands\""
echo ".SH NAME"
echo "vcoil \\- size and characterise moving-coil linear actuators"
echo ".SH SYNOPSIS"
echo ".B vcoil"
echo "COMMAND [options]"
echo ".SH DESCRIPTION"
echo ".nf"
"$BIN" --help | esc
echo ".fi"
echo ".SH COMMANDS"
for c in $("$BIN" --help | awk '/^commands:/{on=1; next} on && /^  [a-z]/{print $1} on && /^$/{exit}'); do
    echo ".SS $c"
    echo ".nf"
    "$BIN" "$c" --help 2>&1 | esc
    echo ".fi"
done
echo ".SH ENVIRONMENT"
echo ".TP"
echo ".B VCOIL_DATA"
echo "the shipped data directory (materials/, wires/, actions/, designs/, profiles/);"
echo "default: ../share/vcoil beside the installed binary, or data/ of the source tree."
echo ".SH FILES"
echo "Relative paths in a design file resolve against the design file's folder;"
echo "a bare material or wire-table name resolves under the data directory."
