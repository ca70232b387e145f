/* main.c - placeholder */
#include <stdio.h>
int main(void) { puts("vcoil"); return 0; }
