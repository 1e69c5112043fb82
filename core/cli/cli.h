/* cli.h — the rdsph subcommands. Each takes argc/argv after the subcommand
 * name and returns an exit code. */
#ifndef RDSPH_CLI_H
#define RDSPH_CLI_H

int rdsph_cli_plugins(int argc, char **argv);
int rdsph_cli_check_plugin(int argc, char **argv);
int rdsph_cli_new_plugin(int argc, char **argv);
int rdsph_cli_run(int argc, char **argv);
int rdsph_cli_profile(int argc, char **argv);
int rdsph_cli_series(int argc, char **argv);
int rdsph_cli_reference(int argc, char **argv);

#endif
