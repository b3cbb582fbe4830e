// LayoutDump.cs — prints the C# marshaller's view of every struct in Opal.Native, in the format
// of layout_dump.c: "<struct> (struct) 0 <Marshal.SizeOf>" and "<struct> <field> <offset> <size>".
// compare_layout.py diffs the two.

using System;
using System.Collections.Generic;
using System.Reflection;
using System.Runtime.InteropServices;
using Opal.Native;

namespace Opal.Tests
{
    public static class LayoutDump
    {
        public static int Main()
        {
            var lines = new List<string>();
            foreach (var type in typeof(OpalNative).Assembly.GetTypes())
            {
                // Nested value types are the compiler's fixed-buffer helpers, not ABI structs.
                if (type.Namespace != "Opal.Native" || !type.IsValueType || type.IsEnum || type.IsNested)
                    continue;
                if (!type.IsLayoutSequential)
                {
                    Console.Error.WriteLine("{0} is not LayoutKind.Sequential", type.Name);
                    return 1;
                }
                lines.Add(string.Format("{0} (struct) 0 {1}", type.Name, Marshal.SizeOf(type)));
                foreach (var field in type.GetFields(BindingFlags.Instance | BindingFlags.Public | BindingFlags.NonPublic))
                {
                    var fieldType = field.FieldType.IsEnum ? Enum.GetUnderlyingType(field.FieldType) : field.FieldType;
                    lines.Add(string.Format("{0} {1} {2} {3}", type.Name, field.Name,
                                            Marshal.OffsetOf(type, field.Name).ToInt64(), Marshal.SizeOf(fieldType)));
                }
            }
            foreach (var line in lines)
                Console.WriteLine(line);
            return lines.Count > 0 ? 0 : 1;
        }
    }
}
